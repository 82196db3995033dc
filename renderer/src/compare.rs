//! How far a frame is from the exact one: the figures `tradeoff` reports and the accuracy tests
//! assert.

use crate::camera::Camera;
use crate::color::{encode_srgb, luminance};
use crate::frame::{Frame, NO_LENS};
use crate::stats::view_angle;
use placement::LensLayout;

/// Error of linear luminance over the eye's pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LuminanceError {
    /// Mean absolute error.
    pub mean: f64,
    /// 99th percentile of the absolute error.
    pub p99: f64,
    /// Mean signed error (`frame` − `exact`): a bias, where a model darkens or brightens the eye.
    pub signed: f64,
    /// Pixels compared: those showing the eye in either frame (not the background colour).
    pub pixels: usize,
}

/// Luminance error of `frame` against `exact` (same size) over the pixels where either shows the
/// eye, that is differs from `background` (linear RGB).
pub fn luminance_error(frame: &Frame, exact: &Frame, background: [f32; 3]) -> LuminanceError {
    luminance_error_where(frame, exact, background, |_| true)
}

/// Where the limb begins: pixels whose first lens (in the exact frame) is seen more than this many
/// degrees off its axis ([`view_angle`]). There a camera ray crosses lens after lens, and what a
/// model does with the light reflected at each shows most.
///
/// Default value for [`limb_error`]: `60` (on a hemisphere seen head-on from afar, the ring
/// beyond sin 60° ≈ 0.87 of its radius in the image: the quarter of its pixels where the bright
/// bias of `traced_reflections` 4 lay).
pub const LIMB_VIEW_ANGLE: f64 = 60.0;

/// [`luminance_error`] over the limb's pixels ([`LIMB_VIEW_ANGLE`]) of `layout` seen from
/// `camera`.
pub fn limb_error(
    frame: &Frame,
    exact: &Frame,
    layout: &LensLayout,
    camera: &Camera,
    background: [f32; 3],
) -> LuminanceError {
    let limb: Vec<bool> = (0..layout.lenses().len() as u32)
        .map(|id| view_angle(layout, camera, id) > LIMB_VIEW_ANGLE)
        .collect();
    luminance_error_where(frame, exact, background, |i| {
        let id = exact.lens_ids.get(i).copied().unwrap_or(NO_LENS);
        id != NO_LENS && limb.get(id as usize).copied().unwrap_or(false)
    })
}

/// [`luminance_error`] over the pixels (by index, row after row) that `keep` selects among those
/// where either frame shows the eye.
pub fn luminance_error_where(
    frame: &Frame,
    exact: &Frame,
    background: [f32; 3],
    keep: impl Fn(usize) -> bool,
) -> LuminanceError {
    assert_eq!(
        (frame.width, frame.height),
        (exact.width, exact.height),
        "frames of one size"
    );
    let bg = background.map(|c| encode_srgb(c as f64));
    let is_bg = |p: &[u8]| p[..3] == bg;
    let signed: Vec<f64> = frame
        .rgba
        .chunks_exact(4)
        .zip(exact.rgba.chunks_exact(4))
        .enumerate()
        .filter(|(i, (a, b))| !(is_bg(a) && is_bg(b)) && keep(*i))
        .map(|(_, (a, b))| luminance(a) - luminance(b))
        .collect();
    if signed.is_empty() {
        return LuminanceError {
            mean: 0.0,
            p99: 0.0,
            signed: 0.0,
            pixels: 0,
        };
    }
    let mut errors: Vec<f64> = signed.iter().map(|e| e.abs()).collect();
    errors.sort_by(f64::total_cmp);
    let p99 = errors[((errors.len() - 1) as f64 * 0.99).round() as usize];
    LuminanceError {
        mean: errors.iter().sum::<f64>() / errors.len() as f64,
        p99,
        signed: signed.iter().sum::<f64>() / signed.len() as f64,
        pixels: errors.len(),
    }
}

/// Jaccard index |a ∩ b| / |a ∪ b| of two id sets (1 when both are empty).
pub fn jaccard(a: &[u32], b: &[u32]) -> f64 {
    let a: std::collections::BTreeSet<u32> = a.iter().copied().collect();
    let b: std::collections::BTreeSet<u32> = b.iter().copied().collect();
    let union = a.union(&b).count();
    if union == 0 {
        return 1.0;
    }
    a.intersection(&b).count() as f64 / union as f64
}
