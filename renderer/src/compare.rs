//! How far a frame is from the exact one: the figures `tradeoff` reports and the accuracy tests
//! assert.

use crate::color::{encode_srgb, luminance};
use crate::frame::Frame;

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
        .filter(|(a, b)| !(is_bg(a) && is_bg(b)))
        .map(|(a, b)| luminance(a) - luminance(b))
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
