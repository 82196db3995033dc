//! The camera samples, shared by the GPU shader (`sample_offset` and `aperture_offset` in
//! common.wgsl) and the CPU tracer so both take the same rays: within a pixel a Hammersley set
//! (stratified along x, base-2 radical inverse along y), and on a focusing camera's aperture the
//! same sequence continued (radical inverses in bases 3 and 5: a 4D Hammersley set, so each sample's
//! pixel and aperture positions are stratified together), each shifted toroidally so that sample 0
//! is the pixel centre and the aperture centre: one sample a pixel is the plain pinhole ray.

/// Offset in [0, 1)² of sample `i` of `spp` from the pixel's corner.
pub fn sample_offset(i: u32, spp: u32) -> (f64, f64) {
    let x = (i as f64 / spp.max(1) as f64 + 0.5).fract();
    let y = (i.reverse_bits() as f64 / 4294967296.0 + 0.5).fract();
    (x, y)
}

/// The radical inverse of `i` in `base`: its digits mirrored about the point, in [0, 1).
fn radical_inverse(mut i: u32, base: u32) -> f64 {
    let (mut inverse, mut scale) = (0.0, 1.0 / base as f64);
    while i > 0 {
        inverse += (i % base) as f64 * scale;
        i /= base;
        scale /= base as f64;
    }
    inverse
}

/// Position of sample `i` on a unit-radius aperture, (0, 0) its centre: the sequence's third and
/// fourth dimensions, mapped onto the disk by Shirley and Chiu's concentric map (which keeps their
/// stratification and areas).
pub fn aperture_offset(i: u32) -> (f64, f64) {
    concentric(
        (radical_inverse(i, 3) + 0.5).fract(),
        (radical_inverse(i, 5) + 0.5).fract(),
    )
}

/// Sample `k` of one randomised estimator (the CPU tracer's sampling to a target error): the
/// Halton point `k` in bases 2 and 3 in the pixel and 5 and 7 on the aperture, every coordinate
/// shifted by `shift` modulo 1 (a Cranley–Patterson rotation). The sequence is progressive (any
/// first `n` points are well spread, so a pixel can take more samples later), each rotated
/// estimator is unbiased, and two with independent shifts are independent: their difference
/// measures their error honestly. Returns the offset in [0, 1)² from the pixel's corner and the
/// position on the unit aperture.
pub fn shifted_halton(k: u32, shift: [f64; 4]) -> ((f64, f64), (f64, f64)) {
    let d = |base, s: f64| (radical_inverse(k, base) + s).fract();
    (
        (d(2, shift[0]), d(3, shift[1])),
        concentric(d(5, shift[2]), d(7, shift[3])),
    )
}

/// Shirley and Chiu's concentric map from the unit square onto the unit disk.
fn concentric(u: f64, v: f64) -> (f64, f64) {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    let quarter = std::f64::consts::FRAC_PI_4;
    let (r, phi) = if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    } else if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    (r * phi.cos(), r * phi.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aperture_samples_start_at_the_centre_and_fill_the_disk_evenly() {
        assert_eq!(aperture_offset(0), (0.0, 0.0));
        let n = 4096;
        let points: Vec<(f64, f64)> = (0..n).map(aperture_offset).collect();
        assert!(points.iter().all(|&(x, y)| x * x + y * y <= 1.0 + 1e-12));
        // Equal areas get equal counts: the inner disk of radius 1/√2 holds half the samples, and
        // each quadrant a quarter, to within the sequence's discrepancy.
        let inner = points.iter().filter(|&&(x, y)| x * x + y * y < 0.5).count();
        assert!((inner as f64 / n as f64 - 0.5).abs() < 0.01, "{inner}");
        let quadrant = points.iter().filter(|&&(x, y)| x > 0.0 && y > 0.0).count();
        assert!(
            (quadrant as f64 / n as f64 - 0.25).abs() < 0.01,
            "{quadrant}"
        );
        // The mean is the centre (no drift to one side).
        let (mx, my) = points
            .iter()
            .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
        assert!((mx / n as f64).abs() < 0.01 && (my / n as f64).abs() < 0.01);
    }
}
