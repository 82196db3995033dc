//! Per-lens statistics of a frame and the pseudopupil they reveal (`render --lens-stats`, the
//! report's `pupil`).
//!
//! A lens's *brightness* is the mean linear luminance of the pixels whose camera ray entered it
//! first. The *dark lenses* are the judged lenses darker than half the median judged lens: the
//! lenses that form the pseudopupil. A lens is judged when it covers at least a quarter of the
//! median lens's pixels (edge-on lenses at the silhouette are not). The pupil's *mean axis* is the normalised sum of their
//! optical axes; its *angle to the camera* is the angle between that axis and the direction from
//! their mean centre to the camera; its *angular radius* is √2 × the RMS angle between each dark
//! lens's axis and the mean axis (exact for axes filling a disk uniformly).

use crate::camera::Camera;
use crate::color::luminance;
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

/// A lens is judged only when it covers at least this fraction of the median lit lens's pixels:
/// lenses seen edge-on at the silhouette, a pixel or two each, say nothing reliable.
pub const MIN_PIXEL_FRACTION: f64 = 0.25;

/// A judged lens is dark when its brightness is below this fraction of the median judged lens.
pub const DARK_FRACTION: f64 = 0.5;

/// Statistics of every lens of `layout` in `frame`, rendered from `camera`.
pub fn lens_stats(frame: &Frame, layout: &LensLayout, camera: &Camera) -> Vec<LensStat> {
    let mut sums = vec![(0u32, 0.0f64); layout.lenses.len()];
    for (id, px) in frame.lens_ids.iter().zip(frame.rgba.chunks_exact(4)) {
        if let Some(sum) = (*id != NO_LENS)
            .then(|| sums.get_mut(*id as usize))
            .flatten()
        {
            sum.0 += 1;
            sum.1 += luminance(px);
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
    let mut pixels: Vec<u32> = stats.iter().map(|s| s.pixels).filter(|&p| p > 0).collect();
    if pixels.is_empty() {
        return Pupil::default();
    }
    pixels.sort_unstable();
    let min_pixels = (pixels[pixels.len() / 2] as f64 * MIN_PIXEL_FRACTION).max(1.0) as u32;
    let judged = |s: &&LensStat| s.pixels >= min_pixels;
    let mut lit: Vec<f64> = stats.iter().filter(judged).map(|s| s.brightness).collect();
    lit.sort_by(f64::total_cmp);
    let median = lit[lit.len() / 2];
    let dark_lenses: Vec<u32> = stats
        .iter()
        .filter(judged)
        .filter(|s| s.brightness < DARK_FRACTION * median)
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

/// Mean sphere tests per pixel over the pixels on the eye (those whose ray made any test), all
/// told and of the walk alone (see [`Frame::walk_tests`]).
pub fn mean_tests_per_pixel(frame: &Frame) -> (f64, f64) {
    let on_eye: Vec<usize> = (0..frame.tests.len())
        .filter(|&i| frame.tests[i] > 0)
        .collect();
    let n = on_eye.len().max(1) as f64;
    let mean = |v: &[u32]| on_eye.iter().map(|&i| v[i] as f64).sum::<f64>() / n;
    (mean(&frame.tests), mean(&frame.walk_tests))
}
